"""Helpers the tests share: real sockets, sessions, processes and files, never stand-ins."""
