"""airfoil: screen low-Reynolds-number airfoils and design the wings of a spinning quadrotor.

Implements the design chain of "Spinning Quadrotor: Hover Thrust Augmentation with Passive
Lifting Surfaces" (Parkala & Kandath): airfoil blending, polars, J-score, planform and loft,
and the spinning-hover simulation. Physics is in SI units throughout the library.
"""

__version__ = "0.1.0"
