"""BOA driven by a logistic chaotic map (IBOA)."""

from __future__ import annotations

from swarmpath.optimizers.base import Param
from swarmpath.optimizers.boa import BOA
from swarmpath.optimizers.chaos import logistic_sequence


class IBOA(BOA):
    """Improved BOA: BOA whose random scalars come from a logistic chaotic map.

    Source: the IPSOBOA paper's comparison algorithm "IBOA" (Table 1), in the
    line of S. Arora and P. Anand, "Chaotic butterfly optimization algorithm
    with application to engineering design", Expert Systems with Applications
    (2018), which replaces BOA's uniform numbers with a chaotic map.

    As :class:`BOA` (same moves, greedy acceptance, sensory-modality update),
    but the scalars r1, r2, e of every butterfly come from one logistic
    sequence ``r <- mu r (1 - r)`` started at r0, consumed in order, three
    values per butterfly per iteration: at iteration t (1-based) butterfly i
    (0-based) takes (r1, r2, e) = orbit values number ``m + 1, m + 2, m + 3``
    with ``m = 3 (N (t - 1) + i)`` (value 1 is the first after r0). The switch
    number r and the partners j != k still come from the rng, so different
    seeds give different runs. The orbit (3 N T values) is generated once per
    run.

    Parameters (Table 1 defaults):
        switch_probability (p) = 0.6, in [0, 1].
        power_exponent (a) = 0.1, in [0, 1].
        sensory_modality (c at t = 0) = 0.01, in (0, inf).
        logistic_r0 (r(0)) = 0.33, in (0, 1).
        logistic_mu (mu) = 4, in (0, 4]. Table 1 prints 0.4: with mu < 1 every
            orbit decays to 0 (0.33, 0.088, 0.032, ...), which would freeze
            the moves to ``x - x_k f``; 4 is the map's chaotic value (docs/model.md §3.4).
            With mu = 4, avoid r0 in {0.25, 0.5, 0.75}: their orbits are fixed
            points or fall to 0.
    """

    name = "iboa"
    parameters = {
        **BOA.parameters,
        "logistic_r0": Param(0.33, 0.0, 1.0, low_open=True, high_open=True, doc="r(0)"),
        "logistic_mu": Param(4.0, 0.0, 4.0, low_open=True, doc="mu of r <- mu r (1 - r)"),
    }

    def _chaotic_scalars(self, N: int, T: int):
        seq = logistic_sequence(self.params["logistic_r0"], self.params["logistic_mu"], 3 * N * T)
        return seq.reshape(T, N, 3).transpose(0, 2, 1)
