# How long a step took: the steady clock (header-only).
vigil_add_library(vigil_timing)
