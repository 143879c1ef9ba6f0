# Benchmarks are added by their issues (csgc bench lives in the driver).
