# An estimator's name in an estimate frame.

uint8[32] name  # ASCII, NUL-terminated
