# Copyright 2026 mobman maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Pairing of the controller's three state topics by their exact stamp."""


class StampSynchronizer:
    """
    Pair messages of several topics that carry exactly the same stamp.

    ``add(slot, stamp_ns, msg)`` stores a message; when every slot holds one
    for the same stamp it returns them (a list in slot order) and forgets
    that stamp and every older one. At most ``depth`` stamps wait at once;
    beyond that the one that has waited longest goes, whatever its stamp, so
    stamps that never pair (a corrupted stamp far in the future) leave as
    new ones come instead of keeping every later state out.
    """

    def __init__(self, slots, depth=10):
        """Pair ``slots`` topics, keeping at most ``depth`` incomplete stamps."""
        self._slots = slots
        self._depth = depth
        self._pending = {}
        self.dropped = 0

    def add(self, slot, ns, msg):
        """Store one message; return the complete set for its stamp or None."""
        entry = self._pending.get(ns)
        if entry is None:
            entry = self._pending[ns] = [None] * self._slots
            if len(self._pending) > self._depth:
                del self._pending[next(iter(self._pending))]     # the longest waiting
                self.dropped += 1
        entry[slot] = msg
        if any(m is None for m in entry):
            return None
        for old in [k for k in self._pending if k <= ns]:
            if old != ns:
                self.dropped += 1
            del self._pending[old]
        return entry

    def clear(self):
        """Forget every waiting message."""
        self._pending.clear()
