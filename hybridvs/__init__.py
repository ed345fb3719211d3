"""hybridvs: a testbed for hybrid 2D/3D ("5D") visual servoing of a robot arm."""

from hybridvs.errors import HybridVSError

__version__ = "0.1.0"
__all__ = ["HybridVSError", "__version__"]
