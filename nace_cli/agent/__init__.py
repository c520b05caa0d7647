"""The NACE agent: observer, hypothesizer, predictor and planner."""
