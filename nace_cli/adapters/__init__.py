"""Adapters: other environments behind the environment interface of ``nace_cli.world.env``.

Nothing in ``world/`` or ``agent/`` imports from here; each adapter imports its third-party
package only when it is used, so the core runs without them.
"""
