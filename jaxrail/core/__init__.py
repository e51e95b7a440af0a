"""Ground floor of jaxrail: the kit every level uses, and nothing else.

- :mod:`~jaxrail.core.checks`: the one validation helper (``require``) and dtype conversion;
- :mod:`~jaxrail.core.safe`: gradient-safe ``sqrt``, norm, division, clamping;
- :mod:`~jaxrail.core.interpolation`: cubic Hermite (centred or monotone slopes) and linear interpolation;
- :mod:`~jaxrail.core.results`: the one result-code enumeration (:data:`RESULT`);
- :mod:`~jaxrail.core.poly`: small fixed-shape polynomial tools (Hurwitz determinants, Sturm sequences);
- :mod:`~jaxrail.core.runtime`: what ``import jaxrail`` sets up (float64, XLA's CPU flags, the persistent
  compilation cache) and the solvers' stored traced programs (:class:`~jaxrail.core.runtime.stored_jit`);
  ``jaxrail.core.cache`` and ``jaxrail.core.xla`` are other names of it.
"""

from .results import RESULT as RESULT
from .results import result_name as result_name
from . import runtime as runtime
from . import cache as cache  # noqa: E402  (another name of runtime)
from . import xla as xla  # noqa: E402  (another name of runtime)
