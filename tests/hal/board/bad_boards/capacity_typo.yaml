# expect: capacity_typo.yaml:7: capacities.pmd.max_object: unknown key (did you mean 'max_objects'?)
format_version: 1
name: typo2
backend: sim
ring_buffers: 4
capacities:
  pmd: {max_object: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
