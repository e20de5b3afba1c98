# expect: empty_capacities.yaml:6: capacities: give the capacities of at least one camera type: pmd, colour
format_version: 1
name: nothing
backend: replay
ring_buffers: 4
capacities: {}
