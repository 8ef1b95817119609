"""Figures, tables, files and the console text of results (the only layer with matplotlib and the
workbook writer)."""
