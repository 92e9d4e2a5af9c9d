"""Reading the replay scenarios and estimators of a `compare` configuration (such as the
replay.yaml that `edgestamp record` writes), to run them here exactly as compare does.

Needs PyYAML (Debian's python3-yaml), imported only when a configuration is read. Scalars are
read as the text written in the file, as yaml-cpp hands them to compare: estimator parameters
reach the plugin unchanged, and card numbers are parsed as compare parses them (multiples of pi
included). `sweep` and `tune` are not expanded: such a file is refused.
"""

import math
import os

from .replay import Replay, ReplayError


class ConfigError(ValueError):
    """A configuration this reader cannot use: "FILE: KEY: what"."""


def parse_number(text):
    """compare's numbers: plain ("20e6", "+1.5") or multiples of pi ("pi/2", "-pi", "3*pi/4")."""
    t = str(text).replace(" ", "")

    def plain(s):
        s = s[1:] if s.startswith("+") else s
        if not s or "_" in s or s.lower() in ("inf", "-inf", "infinity", "-infinity", "nan"):
            return None
        try:
            value = float(s)
        except ValueError:
            return None
        return value if math.isfinite(value) else None

    value = plain(t)
    if value is not None:
        return value
    at = t.find("pi")
    if at < 0:
        return None
    before, after = t[:at], t[at + 2:]
    factor = 1.0
    if before == "-":
        factor = -1.0
    elif before:
        if not before.endswith("*") or plain(before[:-1]) is None:
            return None
        factor = plain(before[:-1])
    divisor = 1.0
    if after:
        if not after.startswith("/") or not plain(after[1:]):
            return None
        divisor = plain(after[1:])
    return factor * math.pi / divisor


def _load(path):
    try:
        import yaml
    except ImportError:
        raise ConfigError(f"{path}: reading a configuration needs PyYAML "
                          "(apt-get install python3-yaml)") from None
    try:
        with open(path, encoding="utf-8") as f:
            document = yaml.load(f, Loader=yaml.BaseLoader)  # every scalar as its text
    except OSError as e:
        raise ConfigError(f"{path}: cannot open: {e.strerror or e}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not YAML: {' '.join(str(e).split())}") from None
    if not isinstance(document, dict):
        raise ConfigError(f"{path}: expected a map at the top level")
    for key in ("sweep", "tune"):
        if key in document:
            raise ConfigError(f"{path}: {key}: not expanded by the Python reader; list the "
                              "variants as estimators")
    return document


class CompareConfig:
    """The scenarios and estimators of a compare configuration."""

    def __init__(self, path):
        self.path = os.fspath(path)
        self.folder = os.path.dirname(os.path.abspath(self.path))
        document = _load(self.path)
        self.plugin = document.get("plugin")
        base = document.get("card")
        if not isinstance(base, dict):
            raise ConfigError(f"{self.path}: card: required, a map")
        scenarios = document.get("scenarios") or [{"name": "default"}]
        self.cards = {}
        for i, s in enumerate(scenarios):
            if not isinstance(s, dict) or "name" not in s:
                raise ConfigError(f"{self.path}: scenarios[{i}]: needs a name")
            card = dict(base)
            card.update(s.get("card") or {})  # merged key by key, as compare does
            self.cards[s["name"]] = card
        self.scenarios = list(self.cards)
        self.estimators = []
        for i, e in enumerate(document.get("estimators") or []):
            if not isinstance(e, dict) or "name" not in e or "type" not in e:
                raise ConfigError(f"{self.path}: estimators[{i}]: needs a name and a type")
            parameters = {k: v for k, v in e.items()
                          if k not in ("name", "type", "plugin", "calibration_file")}
            plugin = self.resolve(e["plugin"]) if "plugin" in e else None
            self.estimators.append({"name": e["name"], "type": e["type"], "plugin": plugin,
                                    "parameters": parameters})

    def resolve(self, written):
        """A path key's value: relative paths are relative to the configuration's folder."""
        return written if os.path.isabs(written) else os.path.join(self.folder, written)

    def replay(self, scenario=None):
        """The Replay of `scenario` (default: the first), a `type: replay` card."""
        name = self.scenarios[0] if scenario is None else scenario
        if name not in self.cards:
            raise ConfigError(f"{self.path}: no scenario '{name}' (has: "
                              f"{', '.join(self.scenarios)})")
        card = self.cards[name]
        if card.get("type") != "replay":
            raise ConfigError(f"{self.path}: scenario '{name}': card.type is "
                              f"'{card.get('type', 'simulated')}', only replay cards are read")

        def number(key, default=None):
            if key not in card:
                if default is None:
                    raise ConfigError(f"{self.path}: card.{key}: required")
                return default
            value = parse_number(card[key])
            if value is None:
                raise ConfigError(f"{self.path}: card.{key}: '{card[key]}' is not a number")
            return value

        def integer(key, default):
            text = card.get(key, str(default))
            if not text.isdigit():
                raise ConfigError(f"{self.path}: card.{key}: '{text}' is not an unsigned "
                                  "integer")
            return int(text)

        try:
            return Replay(self.resolve(card["events"]) if "events" in card else "",
                          clock_hz=number("clock_hz"), rate_hz=number("rate_hz"),
                          counts_per_rev=number("counts_per_rev"),
                          counter_bits=integer("counter_bits", 32),
                          timestamp_bits=integer("timestamp_bits", 32),
                          first_sample_ticks=integer("first_sample_ticks", 0),
                          initial_count=integer("initial_count", 0),
                          initial_position_rad=number("initial_position_rad", 0.0),
                          samples=integer("samples", 0), fifo_depth=integer("fifo_depth", 0),
                          truth=self.resolve(card["truth"]) if card.get("truth") else None)
        except ReplayError as e:
            raise ConfigError(f"{self.path}: scenario '{name}': {e}") from None

    def create_estimators(self, plugin_loader, replay):
        """Every estimator of the configuration for `replay`'s axis, as (name, Estimator).
        `plugin_loader(path_or_None)` returns the Plugin for an estimator's `plugin:` (None:
        the configuration's or the default one)."""
        return [(e["name"], replay.create(plugin_loader(e["plugin"]), e["type"], name=e["name"],
                                          parameters=e["parameters"]))
                for e in self.estimators]
