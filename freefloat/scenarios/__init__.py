"""Scripted scenarios built on the master (one module each)."""
