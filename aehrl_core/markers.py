"""The marker for plugin hook implementations, in a module that imports nothing of aehrl.

``from aehrl_core import hookimpl`` re-exports it; ``@hookimpl def aehrl_register_encoders(registry): ...``.
"""

from __future__ import annotations

import pluggy

#: marker for plugin hook implementations: ``@hookimpl def aehrl_register_encoders(registry): ...``
hookimpl = pluggy.HookimplMarker("aehrl")
