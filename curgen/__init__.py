"""curgen: reference implementation of Narvekar & Stone (2020), Generalizing Curricula for RL."""
