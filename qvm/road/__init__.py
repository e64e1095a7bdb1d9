"""Road profiles, defined over distance and sampled in time for a speed.

Roads defined in space are functions of the distance x [m] from the road's origin, met at
every speed the same; a vehicle at constant speed v sees z_r(t) = z(v t). Every road reports
its *breakpoints* (where it is not smooth), so that a step-size-controlled solver can stop
there. One module per kind of road:

* :mod:`qvm.road.base`: the :class:`Road` interface, the paper's cosine bumps (Table 2 in
  [1]_) and a sine in time;
* :mod:`qvm.road.profile`: a sampled (measured) profile, linear between samples, read from
  CSV, with the start offset, resampling and 250 mm moving average of ASTM E1926 [3]_;
* :mod:`qvm.road.iso8608`: ISO 8608 random roads [2]_ (:class:`ISO8608Spectrum`,
  :class:`ISO8608Road`);
* :mod:`qvm.road.config`: the road of a study config (``road: {type: bumps | iso8608 | csv}``),
  :func:`road_from_config`.

May import: :mod:`qvm.schemas` (the YAML reader, the plausibility warning). A road knows no
vehicle, solver or study (its own :mod:`.config` reads the ``road`` key of a study config into a
road).

References
----------
.. [1] Lajqi, S. et al. (2012). Modeling, simulation and sensitive analyzing of the terrain
   vehicle suspension system.
.. [2] ISO 8608:2016. Mechanical vibration -- Road surface profiles -- Reporting of measured
   data.
.. [3] ASTM E1926-08. Standard practice for computing International Roughness Index of roads
   from longitudinal profile measurements.
"""

from qvm.road.base import (
    KMH,
    PAPER_BUMPS,
    PAPER_ROAD_LENGTH,
    Bump,
    CosineBumps,
    Road,
    RoadError,
    SineInTime,
    paper_road,
)
from qvm.road.config import (
    LENGTH_RTOL,
    ROAD_KEYS,
    ROAD_TYPES,
    driven_past_end,
    road_config,
    road_description,
    road_from_config,
    road_label,
    road_type,
)
from qvm.road.iso8608 import (
    ISO8608_BAND,
    ISO8608_CLASSES,
    ISO8608_N0,
    ISO8608_WAVINESS,
    MAX_WAVINESS,
    ISO8608Road,
    ISO8608Spectrum,
)
from qvm.road.profile import MOVING_AVERAGE_BASE, SampledProfile, warn_unit_slip

__all__ = [
    "KMH",
    "PAPER_BUMPS",
    "PAPER_ROAD_LENGTH",
    "Bump",
    "Road",
    "CosineBumps",
    "SineInTime",
    "SampledProfile",
    "warn_unit_slip",
    "RoadError",
    "paper_road",
    "MOVING_AVERAGE_BASE",
    "ISO8608_N0",
    "ISO8608_CLASSES",
    "ISO8608_BAND",
    "ISO8608_WAVINESS",
    "MAX_WAVINESS",
    "ISO8608Spectrum",
    "ISO8608Road",
    "ROAD_TYPES",
    "ROAD_KEYS",
    "LENGTH_RTOL",
    "road_type",
    "road_label",
    "road_description",
    "road_config",
    "road_from_config",
    "driven_past_end",
]
