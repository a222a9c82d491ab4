# I/O tests
