"""The paper's analyses, built on the models and solvers (no physics derived here).

- :mod:`~regensus.studies.frequency`: the models and the COG positions in the frequency
  domain (Figs 7, 8, 12, 13); :mod:`~regensus.studies.calibration`: a parameter solved for a
  peak frequency.
- :mod:`~regensus.studies.sine`: power against speed on the sine road (Figs 9, 10).
- :mod:`~regensus.studies.specs`: what a random-road study drives: :class:`RoadSpec`,
  :class:`DriveSpec`, :class:`MonteCarloSpec` (plain data, for sweeps and distributed runs).
- :mod:`~regensus.studies.road` (``road_study``: constant speed) and
  :mod:`~regensus.studies.cycle` (``cycle_study``: driving cycles, Fig. 17) share one drive
  set-up, :mod:`~regensus.studies.drive`, and the Monte Carlo engine,
  :mod:`~regensus.studies.montecarlo`.
"""
