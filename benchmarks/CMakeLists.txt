# Estimator cost benchmarks (issue 5).
