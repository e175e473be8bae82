"""What the workflow does, testable without Snakemake, one module per job:

- :mod:`.config`: the workflow config, its checks, studies, speed grids, chunks and cases
  (no solver, no Numba: the DAG is built from it);
- :mod:`.sweep`: a chunk of speeds with continuation, its regime indicators and its dataset;
- :mod:`.branches`: periodic orbits along speed by shooting, their stability changes;
- :mod:`.sfd`: the SFD study (the no-oil resonance on a run-up, the cases, Tables 6-7).

Nothing is imported here, so that importing :mod:`.config` stays light.
"""
