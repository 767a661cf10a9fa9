"""Re-planning after part of a search was flown (issue 14): flown photos -> posterior -> next plan.

:func:`photos_lonlat` reads where photos were taken (our ``.plan`` plus how far it got, a GeoJSON
of photo points, or a PX4 ULog); :func:`posterior` discounts every photographed pixel of the prior
by (1 - P) per photo and renormalises (Bayes' rule for a miss); the next mission is then planned
on that posterior by the ordinary pipeline (``lmpath replan``).
"""

from lmpath.replan.flown import photos_lonlat
from lmpath.replan.posterior import posterior

__all__ = ["photos_lonlat", "posterior"]
