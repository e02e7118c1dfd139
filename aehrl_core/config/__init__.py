"""Strict configuration models and the YAML/JSON loader with file:line errors."""

from aehrl_core.config.loader import Document, format_loc, load, parse_text, read_document, validate

__all__ = ["Document", "format_loc", "load", "parse_text", "read_document", "validate"]
