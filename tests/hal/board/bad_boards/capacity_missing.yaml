# expect: capacity_missing.yaml:7: capacities.colour.max_hull_vertices: missing required key
format_version: 1
name: partial
backend: iidc
ring_buffers: 8
capacities:
  colour:
    max_objects: 8
    max_unseen_objects: 4
    max_pixels_per_object: 65536
