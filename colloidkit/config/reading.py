"""Reading a config file: UTF-8 YAML through a safe loader that refuses repeated keys, and the
check that what it holds is plain data (mappings with string keys, lists, strings, numbers,
booleans, null)."""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any

import yaml

from colloidkit.config.sections import ConfigError


class DuplicateKeyError(yaml.YAMLError):
    """A key given twice in one YAML mapping."""


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping (instead of silently
    keeping the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """A mapping; DuplicateKeyError names a repeated key and both of its lines."""
        first: dict[Any, yaml.Mark] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                seen = first.setdefault(key, key_node.start_mark)
            except TypeError:  # unhashable: the base class reports it
                continue
            if seen is not key_node.start_mark:
                raise DuplicateKeyError(
                    f"duplicate key {key!r} at line {key_node.start_mark.line + 1} (first given "
                    f"at line {seen.line + 1})")
        return super().construct_mapping(node, deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                             lambda loader, node: loader.construct_mapping(node))

#: What a config value may be after YAML parsing.
PLAIN_TYPES = (str, int, float, bool, type(None))


def check_plain(data: Any, path: str = "") -> None:
    """ConfigError naming the first value that is not plain data (a YAML date, ``!!binary``
    bytes, ``!!set``, ...) or the first mapping key that is not a string."""
    where = path or "config"
    if isinstance(data, dict):
        for k, v in data.items():
            if not isinstance(k, str):
                raise ConfigError(f"{where}: key {k!r} is not a string (YAML reads yes/no/on/off "
                                  "as booleans and bare numbers as numbers: quote the key)")
            check_plain(v, f"{path}.{k}" if path else k)
    elif isinstance(data, list):
        for i, v in enumerate(data):
            check_plain(v, f"{where}[{i}]")
    elif isinstance(data, datetime.date):
        raise ConfigError(f"{where}: {data.isoformat()} is a YAML date, not a number or string "
                          "(quote it to give a string)")
    elif isinstance(data, bytes):
        raise ConfigError(f"{where}: a !!binary value is not accepted (give a number or string)")
    elif not isinstance(data, PLAIN_TYPES):
        raise ConfigError(f"{where}: a {type(data).__name__} value is not accepted (give a "
                          "mapping, list, string, number, boolean or null)")


def _decode(p: Path, raw: bytes) -> str:
    """The file's text as UTF-8; ConfigError naming the first undecodable byte."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        hint = " (it looks like UTF-16)" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else ""
        raise ConfigError(f"{p}: not UTF-8 text{hint}: byte 0x{raw[exc.start]:02x} at offset "
                          f"{exc.start}; save the file as UTF-8") from None


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Load a UTF-8 YAML file with StrictLoader (safe, no duplicate keys) and check that it is
    plain data; every failure becomes a ConfigError naming the file."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read: {exc.strerror or exc}") from None
    text = _decode(p, raw)
    try:
        data = yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except DuplicateKeyError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: malformed YAML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{p}: malformed YAML: nested too deeply") from None
    if data is None:
        raise ConfigError(f"{p}: empty config")
    try:
        check_plain(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    return data
