"""The real test bench (X80Pro, Marvelmind, HMC5883L) and its loopback twin.

`config` reads the bench TOML, `session` opens the devices (or the fakes)
behind the drive-base and pose-sensor ports with the watchdog armed, and
`runs` drives the comparison, a run or the UMBmark squares through them.
"""
