"""Name rules shared by both databases: lookup by name, unique names, duplicates."""
from __future__ import annotations


def unique_name(base: str, taken) -> str:
    """*base*, or "base (2)", "base (3)" ... the first not in *taken*; a copy
    of "S (2)" is "S (3)", not "S (2) (2)"."""
    import re
    taken = set(taken)
    if base not in taken:
        return base
    m = re.fullmatch(r"(.*\S) \((\d+)\)", base)
    root, i = (m.group(1), int(m.group(2)) + 1) if m else (base, 2)
    while f"{root} ({i})" in taken:
        i += 1
    return f"{root} ({i})"


def duplicate_names(names) -> list[str]:
    """Names that occur more than once, blanks ignored, in first-seen order."""
    seen, dup = set(), []
    for n in names:
        if n and n in seen and n not in dup:
            dup.append(n)
        seen.add(n)
    return dup


class NamedCollection:
    """A list of named items (fiber types, muscles) with lookup by name or index."""

    _kind = "item"          # for messages: "fiber type", "muscle"
    _default_name = "New"

    def _items(self) -> list:
        raise NotImplementedError

    def __len__(self) -> int:
        return len(self._items())

    def __iter__(self):
        return iter(self._items())

    def __getitem__(self, key):
        items = self._items()
        if isinstance(key, int):
            return items[key]
        for it in items:
            if it.name == key:
                return it
        raise KeyError(f"no {self._kind} {key!r}; the database has {self.names()}")

    def __contains__(self, name) -> bool:
        return any(it.name == name for it in self._items())

    def names(self) -> list[str]:
        return [it.name for it in self._items()]

    def index(self, name: str) -> int:
        for i, it in enumerate(self._items()):
            if it.name == name:
                return i
        raise KeyError(f"no {self._kind} {name!r}; the database has {self.names()}")

    def unique_name(self, base: str) -> str:
        """A name not used in this database, derived from *base*."""
        return unique_name(base or self._default_name, self.names())

    def duplicate_names(self) -> list[str]:
        return duplicate_names(self.names())
