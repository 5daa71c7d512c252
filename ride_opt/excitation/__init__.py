"""Road excitation: PSDs of ISO 8608 / thesis roads, random profiles, the half-sine bump."""
