"""Fake devices that speak the bench's real protocols, for tests and `rlsdrive bench --fake`.

They sit above `rlsdrive.hw` (whose codecs they use) and `rlsdrive.sim`
(whose plant they move); nothing in the core imports them.
"""
