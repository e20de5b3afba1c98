# expect: unknown_key.yaml:5: ring_bufers: unknown key (did you mean 'ring_buffers'?)
format_version: 1
name: typo
backend: sim
ring_bufers: 4
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
