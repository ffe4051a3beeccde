"""MetaBox's UAV problem set, like for like (docs/metabox.md, docs/model.md §9).

MetaBox (MetaEvo/MetaBox v2; PyPI ``metaevobox``) compares meta-black-box optimizers; its UAV
set ports Shehadeh & Kudela (arXiv 2501.14503) on SPSO's model with generated terrain:

* :mod:`~swarmpath.metabox.generator`: its custom-mode instances from ``RandomState(3849)``;
* :mod:`~swarmpath.metabox.cost`: its cost (``[cost] model = "metabox"``, and the corrected
  reading of its terrain term, ``"metabox-corrected"``);
* :mod:`~swarmpath.metabox.scenarios`: the instances as scenarios ``metabox-uav-0`` .. ``-55``;
* :mod:`~swarmpath.metabox.models`: a user's own ``Model56.pkl`` (``metabox-uav-standard-N``);
* :mod:`~swarmpath.metabox.baselines`: MetaBox's DE, PSO and CMA-ES at its settings.

Nothing here is imported by ``import swarmpath``; the encoding is ``spherical-metabox``
(:mod:`swarmpath.encoding`).
"""

BUDGET = 2500
"""MetaBox's evaluation budget on its UAV set (``config.maxFEs`` for ``uav``)."""
FREE_NODES = 10
"""Free nodes per path (MetaBox's ``dv``): 30-D vectors."""
