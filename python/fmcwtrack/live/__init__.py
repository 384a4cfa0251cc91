"""Live radar input and output: the DCA1000EVM protocol and receiver, the mmWave demo CLI, the
real-time pipeline, Foxglove publishing and MCAP recording, and fake devices for replay
(docs/live.md)."""
