# expect: format_version.yaml:2: format_version: unsupported format version 2 (this build reads version 1)
format_version: 2
name: future
backend: sim
ring_buffers: 4
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
