"""Write one benchmark's section of docs/performance.md (each section belongs to one script)."""
import os
import re


def replace_section(path, text):
    """Replace the section whose ``## `` heading opens ``text``, or append it."""
    heading = text.splitlines()[0]
    old = open(path, encoding='utf-8').read() if os.path.exists(path) else '# Performance\n'
    pattern = re.compile(r'^' + re.escape(heading) + r'\n.*?(?=^## |\Z)', re.S | re.M)
    if pattern.search(old):
        new = pattern.sub(lambda _: text.rstrip('\n') + '\n\n', old, count=1)
    else:
        new = old.rstrip('\n') + '\n\n' + text
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(new.rstrip('\n') + '\n')
