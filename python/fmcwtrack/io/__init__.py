"""File formats: DCA1000 raw captures and the CSV interchange schemas."""

from .dca1000 import Dca1000Reader, read_dca1000, write_dca1000

__all__ = ["Dca1000Reader", "read_dca1000", "write_dca1000"]
