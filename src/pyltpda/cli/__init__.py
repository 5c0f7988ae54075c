"""The ``pyltpda`` command."""
