"""Outputs: cycle files, tables, figures, the HTML report and progress displays."""
