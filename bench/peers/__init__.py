"""Peer tools run side by side with chainsat on the same problem (optional bench extras)."""
