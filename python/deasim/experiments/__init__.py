"""The seed's experiments and figures: scenarios, load scenarios, the paper, the claims, the committed references, the one Python formulation of the seed's equations and the scipy twin."""
