"""Drivers for the thesis's test bench: pure codecs here, transports beside them.

Only `rlsdrive.hw` may import sockets, serial ports and I2C buses; the codecs
(`x80_protocol`, `marvelmind_protocol`) are pure bytes <-> values.
"""
