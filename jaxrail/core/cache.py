"""Another name of :mod:`jaxrail.core.runtime`, where the XLA flags, float64, the persistent compilation cache and the
stored programs (``stored_jit``) live: ``jaxrail.core.cache`` *is* that module, so existing imports keep working."""

import sys

from . import runtime as _runtime

sys.modules[__name__] = _runtime
