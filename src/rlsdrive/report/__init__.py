"""Figures, tables, files and the console text of results (the only layer with matplotlib and xlsxwriter)."""
