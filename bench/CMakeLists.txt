# Benchmarks and the scripts that regenerate docs/benchmarks/.
