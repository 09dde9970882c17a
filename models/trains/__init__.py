"""Trains as data: ordered cars, their couplings, axle positions and static axle loads (SI).

A :class:`~models.trains.train.Train` is an ordered tuple of cars, front to rear, joined by
:class:`~models.trains.cars.Coupling` s. A car is either

* a :class:`~models.trains.cars.SuspendedCar`: the paper's car body on two bogies with two
  wheelsets each, with the field names, units and single-rail convention of
  :class:`models.parameters.VehicleParams` (docs/paper-reading.md §1-§3): whole masses and
  inertias, primary k_pz, c_pz per wheelset and secondary k_tz, c_tz per bogie, both sides of
  the vehicle together, all on the model's one rail line; so one car maps 1:1 onto today's
  ``[vehicle]`` table; or
* an :class:`~models.trains.cars.AxleLoadCar`: axle positions relative to the car's front and
  constant axle loads (a load model such as EN 1991-2's HSLM-A, or moving forces).

A coupling either joins two coupling planes ``gap`` apart or is *articulated*: the cars share
the bogie at the joint (Jacobs bogie), as in HSLM-A and in articulated trainsets.

One module per job; this package imports none of them, so importing one loads only what it
needs:

* :mod:`models.trains.cars`: the two kinds of car, the coupling, ``G_STANDARD`` and the value
  check they share (``checked_number``);
* :mod:`models.trains.train`: :class:`~models.trains.train.Train`, its axles, loads, bogies;
* :mod:`models.trains.tables`: cars and trains as TOML tables and back (``train_from_table``,
  ``train_table``, ``train_from_vehicle``);
* :mod:`models.trains.hslm`: the HSLM-A trains of EN 1991-2:2003 Annex E (``hslm_a``);
* :mod:`models.trains.library`: the library file ``train_library.toml`` (package data of this
  package), ``library``, ``names``, ``train``, and a scenario's ``[train]`` table
  (``train_from_scenario``);
* :mod:`models.trains.summary`: ``TrainSummary``, one line of ``slabtrack trains``.

Every check raises :class:`models.errors.InputError` (a :class:`~models.errors.ParameterError`)
whose one-line message names the field, the value and what is allowed.

References
----------
.. [1] EN 1991-2:2003, Eurocode 1: Actions on structures - Part 2: Traffic loads on bridges,
   Annex E (HSLM), Table E.1 and Figure E.2.
.. [2] D. Cantero, TTB-2D: Train-Track-Bridge interaction simulation tool for Matlab,
   SoftwareX 20 (2022) 101253 (the reduction of 3D vehicle data to the vertical plane).
"""
