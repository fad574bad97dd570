"""Committed experiment commands that write results/ (each with meta.json)."""
