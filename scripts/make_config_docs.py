"""Write config/README.md (every study config key) from rtvcore/settings/schemas/config.schema.yaml.

Run after changing the schema: ``.venv/bin/python scripts/make_config_docs.py``
(tests/test_config.py fails while the file is out of date).
"""

from pathlib import Path

from rtvcore.settings.config import config_docs

if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "config" / "README.md"
    out.write_text(config_docs())
    print(f"{out}: written")
