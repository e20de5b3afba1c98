# expect: affinity_not_a_list.yaml:6: cpu_affinity: expected a sequence, got '0'
format_version: 1
name: scalar
backend: sim
ring_buffers: 4
cpu_affinity: 0
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
