"""Foundations every layer uses: argument checks, the numeric tolerance, atomic files, safe text, untrusted config files, lazy exports."""
