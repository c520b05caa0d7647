"""The terminal UI: the live view, its frames and rendering, raw keys, and `nace play`."""
