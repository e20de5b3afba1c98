# expect: ring_buffers_range.yaml:5: ring_buffers: must be in [2, 64], got 1
format_version: 1
name: one-buffer
backend: sim
ring_buffers: 1
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
