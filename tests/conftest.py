"""Test-session defaults: no background C compilation of model functions (a cold cache would start a
minute-long compiler run per model); tests of the compiled path ask for it explicitly."""
import os

os.environ.setdefault("PERIODIC_OCP_COMPILE", "0")
