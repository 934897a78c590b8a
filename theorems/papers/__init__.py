"""The papers whose claims the suite checks, one subpackage each, each defining ``PAPER``.

A paper's package uses the engine (:mod:`theorems.claim`, :mod:`theorems.campaign`,
:mod:`verify.response`, ...); the engine reaches a paper only through
:mod:`theorems.registry`.
"""
