"""Knowledge files: what an agent learned (rules with evidence, focus counts, the config that
shaped it) as versioned JSON, written atomically and read with every field checked."""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import REACH, Focus, Knowledge, within_reach
from nace_cli.agent.rules import Evidence, Rule
from nace_cli.agent.state import UNKNOWN_GLYPH
from nace_cli.atomic import write_atomic
from nace_cli.errors import KnowledgeError

FORMAT = "nace-knowledge"
VERSION = 1
DEFAULT_DIR = Path(".nace")
MAX_BYTES = 64 * 1024 * 1024


@dataclass
class SavedKnowledge:
    level: str
    knowledge: Knowledge
    focus: Focus
    config: dict
    steps: int
    saved: str = ""


def default_path(level: str, directory: Path = DEFAULT_DIR) -> Path:
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in level) or "level"
    return directory / f"{safe}.json"


def latest(directory: Path = DEFAULT_DIR) -> Path:
    """The most recently saved knowledge file in ``directory``."""
    files = sorted(directory.glob("*.json"), key=lambda p: p.stat().st_mtime) \
        if directory.is_dir() else []
    if not files:
        raise KnowledgeError(f"no knowledge files in {directory}/ yet; run `nace run LEVEL` "
                             "first or give a PATH")
    return files[-1]


def rule_to_json(rule: Rule, evidence: Evidence) -> dict:
    return {
        "action": rule.action,
        "inventory": list(rule.inventory),
        "conditions": [[dc, dr, value] for dr, dc, value in rule.conditions],
        "result": rule.result,
        "reward": rule.reward,
        "inventory_after": list(rule.inventory_after),
        "where": None if rule.where is None else [rule.where[1], rule.where[0]],
        "positive": evidence.positive,
        "negative": evidence.negative,
    }


def to_json(saved: SavedKnowledge) -> dict:
    return {
        "format": FORMAT,
        "version": VERSION,
        "level": saved.level,
        "saved": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "steps": saved.steps,
        "config": saved.config,
        "focus": {"members": saved.focus.members, "self": saved.focus.self_counts},
        "losses_end_episodes": saved.knowledge.losses_end_episodes,
        "rules": [rule_to_json(r, e) for r, e in sorted(saved.knowledge.rules.items())],
        "forgotten": [rule_to_json(r, e) for r, e in sorted(saved.knowledge.forgotten.items())],
    }


def save(saved: SavedKnowledge, path: Path) -> None:
    """Write atomically: a temporary file in the same folder, then a rename over the old one."""
    text = json.dumps(to_json(saved), indent=1, ensure_ascii=False) + "\n"
    write_atomic(Path(path), lambda out: out.write(text), error=KnowledgeError)


def check_writable(path: Path, level: str) -> None:
    """Refuse, before a run starts, to overwrite a file that is not knowledge of this level."""
    if path.is_dir():
        raise KnowledgeError("is a directory; give a file to save knowledge to", path)
    if path.exists():
        try:
            existing = load(path)
        except KnowledgeError as error:
            raise KnowledgeError(f"exists and is not a knowledge file ({error.message}); "
                                 "refusing to overwrite it", path) from None
        if existing.level != level:
            raise KnowledgeError(f"holds knowledge of level '{existing.level}'; refusing to "
                                 f"overwrite it with knowledge of '{level}'", path)


def load(path: Path, level: Optional[str] = None) -> SavedKnowledge:
    if not path.exists():
        raise KnowledgeError("no such knowledge file", path)
    if path.is_dir():
        raise KnowledgeError("is a directory, not a knowledge file", path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise KnowledgeError(f"larger than {MAX_BYTES} bytes", path)
        raw = path.read_bytes()
    except OSError as error:
        raise KnowledgeError(f"cannot read: {error.strerror}", path) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise KnowledgeError("not UTF-8 text, not a knowledge file", path) from None
    if not text.strip():
        raise KnowledgeError("empty file, not a knowledge file", path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise KnowledgeError(f"not valid JSON ({error.msg}); truncated or corrupt?", path,
                             error.lineno, error.colno) from None
    return from_json(data, path, level)


def from_json(data: Any, path: Path, level: Optional[str] = None) -> SavedKnowledge:
    def fail(message: str):
        raise KnowledgeError(message, path)

    if not isinstance(data, dict) or data.get("format") != FORMAT:
        fail(f"not a knowledge file (no \"format\": \"{FORMAT}\")")
    version = data.get("version")
    if version != VERSION:
        fail(f"knowledge file version {version!r}; this nace reads version {VERSION}")
    saved_level = data.get("level")
    if not isinstance(saved_level, str):
        fail("\"level\" must be a string")
    if level is not None and saved_level != level:
        fail(f"knowledge of level '{saved_level}', not of '{level}'")
    knowledge = Knowledge()
    for key, target in (("rules", knowledge.rules), ("forgotten", knowledge.forgotten)):
        entries = data.get(key, [])
        if not isinstance(entries, list):
            fail(f"\"{key}\" must be a list")
        for number, entry in enumerate(entries, start=1):
            try:
                rule, evidence = _rule_from_json(entry)
            except (KeyError, TypeError, ValueError) as error:
                fail(f"{key} entry {number} is malformed ({error})")
            target[rule] = evidence
    ending = data.get("losses_end_episodes")
    if ending is None:  # a file from before this was kept: any loss it knows may end episodes
        ending = any(rule.reward < 0 for rule in [*knowledge.rules, *knowledge.forgotten])
    if not isinstance(ending, bool):
        fail("\"losses_end_episodes\" must be true or false")
    knowledge.losses_end_episodes = ending
    focus = Focus()
    raw_focus = data.get("focus", {})
    try:
        focus.members = {str(k): int(v) for k, v in raw_focus.get("members", {}).items()}
        focus.self_counts = {str(k): int(v) for k, v in raw_focus.get("self", {}).items()}
    except (AttributeError, TypeError, ValueError):
        fail("\"focus\" is malformed")
    config = data.get("config", {})
    if not isinstance(config, dict):
        fail("\"config\" must be an object")
    steps = data.get("steps", 0)
    if not isinstance(steps, int) or steps < 0:
        fail("\"steps\" must be a whole number")
    return SavedKnowledge(saved_level, knowledge, focus, config, steps, str(data.get("saved", "")))


def _glyph(value: Any) -> str:
    if not isinstance(value, str) or len(value) != 1 or value == UNKNOWN_GLYPH:
        raise ValueError(f"a glyph must be one character other than '{UNKNOWN_GLYPH}', "
                         f"got {value!r}")
    return value


def _int(value: Any) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise ValueError(f"expected a whole number, got {value!r}")
    return value


def _ints(value: Any) -> tuple[int, ...]:
    if not isinstance(value, list):
        raise ValueError(f"expected a list of whole numbers, got {value!r}")
    return tuple(_int(v) for v in value)


def _rule_from_json(entry: dict) -> tuple[Rule, Evidence]:
    if not isinstance(entry, dict):
        raise TypeError("not an object")
    conditions = []
    for condition in entry["conditions"]:
        dx, dy, value = condition
        dx, dy = _int(dx), _int(dy)
        if not within_reach(dy, dx):
            raise ValueError(f"offset [{dx}, {dy}] lies outside the cross of radius {REACH} "
                             "and the diagonals next to it, where rules are made")
        conditions.append((dy, dx, _glyph(value)))
    if not conditions:
        raise ValueError("a rule needs preconditions")
    where = entry.get("where")
    if where is not None:
        x, y = _ints(where)
        where = (y, x)
    action = entry["action"]
    if not isinstance(action, str):
        raise ValueError("action must be a string")
    reward, positive, negative = (_int(entry[key]) for key in ("reward", "positive", "negative"))
    if positive < 0 or negative < 0 or positive + negative == 0:
        raise ValueError("evidence must be whole numbers, not both zero")
    rule = Rule(action, _ints(entry["inventory"]), tuple(sorted(conditions)),
                _glyph(entry["result"]), reward, _ints(entry["inventory_after"]), where)
    return rule, Evidence(positive, negative)


def snapshot(level: str, knowledge: Knowledge, focus: Focus, config: AgentConfig,
             steps: int) -> SavedKnowledge:
    return SavedKnowledge(level, knowledge, focus, config.as_dict(), steps)
