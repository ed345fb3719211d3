"""Image processing: detection of the target markers in rendered images."""
