"""Sub-commands of the ``swarmpath`` CLI (see ``swarmpath.cli``)."""
