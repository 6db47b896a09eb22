"""The CRC of ``unitree_hg`` LowCmd_ / LowState_ messages, from the published specification.

The robot refuses a command whose ``crc`` field does not match, and a client must refuse a
state that does not.  The specification (Unitree SDK, ``utils/crc``):

1. lay the message out as its C struct: little-endian, natural alignment (4-byte aligned,
   zero padding) — 1004 bytes for LowCmd_, 2092 for LowState_;
2. read it as little-endian 32-bit words and drop the last word (the ``crc`` field itself);
3. run CRC-32 with polynomial 0x04C11DB7, initial value 0xFFFFFFFF, no reflection and no
   final XOR over those words, each word most significant bit first.

:func:`crc32_words_reference` is that routine bit by bit, as written in the specification
(slow: the tests use it as the reference).  :func:`crc32_core` computes the same number at C
speed through :func:`zlib.crc32`: an MSB-first CRC equals the bit-reversal of the reflected
CRC over the bit-reversed input, and zlib's pre/post inversion is undone around it.
"""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["crc32_core", "crc32_words_reference", "crc_of_c_layout"]

POLYNOMIAL = 0x04C11DB7
_BITREV8 = bytes(int(f"{i:08b}"[::-1], 2) for i in range(256))


def _bitrev32(x: int) -> int:
    return int(f"{x:032b}"[::-1], 2)


def crc32_words_reference(words: list[int]) -> int:
    """The specification's routine, one bit at a time (reference for tests; ~5 ms per message)."""
    crc = 0xFFFFFFFF
    for word in words:
        bit = 1 << 31
        for _ in range(32):
            if crc & 0x80000000:
                crc = ((crc << 1) & 0xFFFFFFFF) ^ POLYNOMIAL
            else:
                crc = (crc << 1) & 0xFFFFFFFF
            if word & bit:
                crc ^= POLYNOMIAL
            bit >>= 1
    return crc


def crc32_core(words_be: bytes) -> int:
    """CRC of 32-bit words given as big-endian bytes (each word MSB first), fast."""
    reflected = zlib.crc32(words_be.translate(_BITREV8), 0) ^ 0xFFFFFFFF
    return _bitrev32(reflected)


def crc_of_c_layout(c_struct: bytes) -> int:
    """CRC of a message laid out as its C struct (``len % 4 == 0``); the last word is the crc field."""
    if len(c_struct) % 4:
        raise ValueError(f"C layout of {len(c_struct)} bytes is not word aligned")
    words = np.frombuffer(c_struct, dtype="<u4")[:-1]
    return crc32_core(words.astype(">u4").tobytes())
