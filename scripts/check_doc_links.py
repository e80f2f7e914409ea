#!/usr/bin/env python3
"""Checks that the manual's and the notes' references resolve.

1. Every relative link (and its #anchor) in README.md, docs/*.md and notes/*.md names a file
   that exists and, for a page, a heading it has (GitHub's anchors) or an <a id>.
2. Every mention of docs/<page>.md#anchor or docs/<page>.md, "Section" (also notes/) in the
   tracked sources, scripts and pages names a page that exists and a heading (or bold
   paragraph title) it has.

    python3 scripts/check_doc_links.py      # prints what does not resolve; exit 1 if any
"""

import glob
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def anchor_of(heading):
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def sections(path):
    """The page's anchors (GitHub's, numbered when repeated; <a id>) and section titles."""
    anchors, titles, seen, in_code = set(), [], {}, False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code:
            continue
        anchors.update(re.findall(r'<a id="([^"]+)"', line))
        titles += re.findall(r"\*\*([^*]+)\*\*", line)
        m = re.match(r"^#{1,6}\s+(.*?)\s*$", line)
        if m:
            titles.append(m.group(1))
            a = anchor_of(m.group(1))
            n = seen.get(a, 0)
            seen[a] = n + 1
            anchors.add(a if n == 0 else f"{a}-{n}")
    return anchors, titles


def check_links(bad):
    pages = [os.path.join(ROOT, "README.md")]
    pages += sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
    pages += sorted(glob.glob(os.path.join(ROOT, "notes", "*.md")))
    ok = 0
    for page in pages:
        text = re.sub(r"```.*?```", "", open(page, encoding="utf-8").read(), flags=re.S)
        for target in re.findall(r"!?\[[^\]]*\]\(([^)\s]+)\)", text):
            if re.match(r"^[a-z]+:", target):
                continue  # http:, mailto:
            path, _, anchor = target.partition("#")
            full = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
            where = f"{os.path.relpath(page, ROOT)}: {target}"
            if "../shared/" in target or not full.startswith(ROOT):
                bad.append(f"outside the repository: {where}")
            elif not os.path.exists(full):
                bad.append(f"no such file: {where}")
            elif anchor and full.endswith(".md") and anchor not in sections(full)[0]:
                bad.append(f"no such anchor: {where}")
            else:
                ok += 1
    return len(pages), ok


def check_mentions(bad):
    files = subprocess.run(["git", "-C", ROOT, "ls-files", "--cached", "--others",
                            "--exclude-standard"], capture_output=True, text=True).stdout.split()
    ok = 0
    for name in files:
        if name.startswith("datasets/"):
            continue
        try:
            text = open(os.path.join(ROOT, name), encoding="utf-8").read()
        except (OSError, UnicodeDecodeError):
            continue
        flat = re.sub(r"\s*\n\s*(//|#)?\s*", " ", text)  # comments wrapped over lines
        for m in re.finditer(r'\b((?:docs|notes)/[\w.-]+\.md)(#[\w-]+)?(?:,? *\(?"([^"]+)")?',
                             flat):
            page, anchor, quoted = m.groups()
            full = os.path.join(ROOT, page)
            if not os.path.exists(full):
                bad.append(f"no such page: {name}: {page}")
                continue
            anchors, titles = sections(full)
            if anchor and anchor[1:] not in anchors:
                bad.append(f"no such anchor: {name}: {page}{anchor}")
            elif quoted and not anchor and not any(quoted.lower() in t.lower() for t in titles):
                bad.append(f'no such section: {name}: {page} "{quoted}"')
            else:
                ok += 1
    return ok


def main():
    bad = []
    pages, links = check_links(bad)
    mentions = check_mentions(bad)
    for b in bad:
        print(b)
    print(f"{pages} pages: {links} relative links resolve; {mentions} mentions of docs/ and "
          f"notes/ pages in the sources resolve; {len(bad)} do not")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
