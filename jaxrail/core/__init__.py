"""Ground floor of jaxrail: the kit every level uses, and nothing else.

- :mod:`~jaxrail.core.checks`: the one validation helper (``require``) and dtype conversion;
- :mod:`~jaxrail.core.safe`: gradient-safe ``sqrt``, norm, division, clamping;
- :mod:`~jaxrail.core.interpolation`: cubic Hermite (centred or monotone slopes) and linear interpolation;
- :mod:`~jaxrail.core.results`: the one result-code enumeration (:data:`RESULT`);
- :mod:`~jaxrail.core.poly`: small fixed-shape polynomial tools (Hurwitz determinants, Sturm sequences);
- :mod:`~jaxrail.core.cache`, :mod:`~jaxrail.core.xla`: the persistent compilation cache (with the solvers' stored
  traced programs, :class:`~jaxrail.core.cache.stored_jit`) and the XLA flags that ``import jaxrail`` sets up.
"""

from .results import RESULT as RESULT
from .results import result_name as result_name
