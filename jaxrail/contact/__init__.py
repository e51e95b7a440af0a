"""Level L2 of the theory (report section 46): normal and tangential wheel–rail contact.

- Hertz's normal contact (46,15–16): :func:`hertz_coefficients`, :func:`hertz_contact`, :func:`hertz_normal_force`.
- Kalker's linear theory (46,21–22): :func:`kalker_coefficients`, :func:`circular_kalker_coefficients`,
  :func:`creep_coefficients`, :func:`circular_creep_coefficient`, :func:`linear_creep_forces`.
- Creep-force laws behind :class:`AbstractCreepLaw` (``T_x, T_y = law(ν_x, ν_y, φ, patch, N)``): :class:`Levi` (46,17),
  :class:`Chartet` (46,19), :class:`VermeulenJohnson`, :class:`ShenHedrickElkins`, :class:`Polach`, :class:`Fastsim`.
"""

from .base import AbstractCreepLaw as AbstractCreepLaw
from .base import ContactPatch as ContactPatch
from .chartet import Chartet as Chartet
from .fastsim import Fastsim as Fastsim
from .hertz import complete_elliptic_integrals as complete_elliptic_integrals
from .hertz import hertz_coefficients as hertz_coefficients
from .hertz import hertz_contact as hertz_contact
from .hertz import hertz_normal_force as hertz_normal_force
from .hertz import HertzContact as HertzContact
from .hertz import circular_patch_radius as circular_patch_radius
from .kalker import circular_creep_coefficient as circular_creep_coefficient
from .kalker import circular_kalker_coefficients as circular_kalker_coefficients
from .kalker import creep_coefficients as creep_coefficients
from .kalker import kalker_coefficients as kalker_coefficients
from .kalker import kalker_stiffnesses as kalker_stiffnesses
from .kalker import kalker_table as kalker_table
from .kalker import linear_creep_forces as linear_creep_forces
from .levi import Levi as Levi
from .polach import Polach as Polach
from .shen_hedrick_elkins import ShenHedrickElkins as ShenHedrickElkins
from .vermeulen_johnson import VermeulenJohnson as VermeulenJohnson
