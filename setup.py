"""The optional C extension of vine_mujoco (all other metadata is in pyproject.toml).

``vine_mujoco/physics/_guard.c`` turns a MuJoCo error inside the compiled settle into a
Python exception (see docs/physics-direct-calls.md). It is optional: where it does not
build (no C compiler) the install still succeeds and the settle runs in Python, with a
warning.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "vine_mujoco.physics._guard",
            sources=["vine_mujoco/physics/_guard.c"],
            optional=True,
        )
    ]
)
