# expect: missing_capacities.yaml: capacities: missing required key
format_version: 1
name: bare
backend: sim
ring_buffers: 4
