"""Shipped robot descriptions (the top-level urdf/ folder, installed as package data)."""
