"""Physics terms of the WCSPH scheme (Gu et al. 2017 §2; SPHysics v2 conventions).

One module per term, each a small pure scalar function of per-pair quantities;
:mod:`sphillway.physics.rates` composes them into the interaction pass.
"""
