# test_*: frame paths over socketpair and openpty; oracle_*: python-can (Debian python3-can) as
# the independent other end (host only).
vigil_module_tests(hal_can DEPS vigil_hal_can vigil_controller vigil_hal_posix)
