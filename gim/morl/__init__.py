"""Phase 2: policy coverage sets on the multi-objective scenarios."""
