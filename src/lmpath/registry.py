"""A small typed registry: one per family of interchangeable algorithms, keyed by the CLI name."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

from lmpath.errors import ConfigError

T = TypeVar("T")


class Registry(Generic[T]):
    """Maps names (as the CLI accepts them) to factories of one kind of component.

    Examples
    --------
    >>> reg: Registry[int] = Registry("number")
    >>> @reg.register("one")
    ... def _one() -> int:
    ...     return 1
    >>> reg.create("one")
    1
    >>> reg.names()
    ('one',)
    """

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._factories: dict[str, Callable[..., T]] = {}

    def register(self, name: str) -> Callable[[Callable[..., T]], Callable[..., T]]:
        """Decorator that registers a factory (a class or a function) under ``name``."""

        def deco(factory: Callable[..., T]) -> Callable[..., T]:
            if name in self._factories:
                raise ValueError(f"{self.kind} {name!r} is registered twice")
            self._factories[name] = factory
            return factory

        return deco

    def get(self, name: str) -> Callable[..., T]:
        """The factory registered under ``name``; a :class:`ConfigError` lists the choices."""
        try:
            return self._factories[name]
        except KeyError:
            choices = ", ".join(sorted(self._factories)) or "(none)"
            raise ConfigError(f"unknown {self.kind} {name!r}; choose one of: {choices}") from None

    def create(self, name: str, *args: object, **kwargs: object) -> T:
        """Build the component registered under ``name``."""
        return self.get(name)(*args, **kwargs)

    def names(self) -> tuple[str, ...]:
        """Registered names, sorted."""
        return tuple(sorted(self._factories))

    def __contains__(self, name: object) -> bool:
        return name in self._factories

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())
