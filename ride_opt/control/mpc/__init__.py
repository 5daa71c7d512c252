"""Model-predictive seat-damper control (thesis app. E): ZOH seat step, NLP, NMPC controllers, condensed QP."""
