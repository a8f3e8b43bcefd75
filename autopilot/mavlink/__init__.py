"""The vehicle's protocol services: pure, each takes a message and the time and returns the
messages to send (docs/architecture.md)."""
