"""The operator's screen as a web dashboard: live pose, Start, Stop, results (docs/dashboard.md)."""
