"""Keep-out zones for the elbow and the arm's links, as exact (or certified) arm-angle sets.

The self-motion turns the elbow about the line shoulder-wrist, so every point of the upper
arm and the forearm moves on a circle as the arm angle varies, and keeping a point or a
capsule out of a shape becomes an inequality in psi. Modules: ``shapes`` (the keep-out
shapes: :class:`Plane`, :class:`Sphere`, :class:`Box`, :class:`Cylinder`), ``body`` (the
arm's capsules, :class:`ArmBody`, and their circles), ``arcs`` (sets of arm angles, exact
and certified), ``clear_sets`` (the clear arm angles of poses, merged into the feasible
sets), ``single`` (the one-pose float path), ``clearance`` (the clearance of joint values, to
verify trajectories), ``description`` (zones and capsules as a plain dict, for files).
"""

from .body import DEFAULT_LINK_RADIUS, ArmBody, arm_body, body_points
from .clear_sets import keep_out_of
from .clearance import body_clearance
from .description import keep_out_description, keep_out_from_description
from .shapes import Box, Cylinder, Plane, Sphere, as_keep_out

__all__ = ["Plane", "Sphere", "Box", "Cylinder", "ArmBody", "DEFAULT_LINK_RADIUS", "arm_body", "as_keep_out",
           "body_points", "body_clearance", "keep_out_of",
           "keep_out_description", "keep_out_from_description"]
