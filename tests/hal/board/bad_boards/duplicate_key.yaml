# expect: duplicate_key.yaml:6: ring_buffers: duplicate key (first given at line 5)
format_version: 1
name: dup
backend: sim
ring_buffers: 4
ring_buffers: 8
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
