#!/usr/bin/env python3
"""docs/ARCHITECTURE.md against the code: the module dependency table must equal both the
`animkit_module(NAME DEPS ...)` lines of CMakeLists.txt and the modules each module's sources
and headers include; public headers (include/) must not include private ones (src/); every
module folder must have its tests folder. Exit 1 with the differences."""
import os
import re
import sys

root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..'))
errors = []

cmake = open(os.path.join(root, 'CMakeLists.txt'), encoding='utf-8').read()
declared = {}
for m in re.finditer(r'animkit_module\((\w+)((?:\s+[^)]*)?)\)', cmake):
    name, rest = m.group(1), m.group(2)
    deps = rest.split('PRIVATE')[0]
    declared[name] = sorted(d[len('animkit_'):] for d in deps.split() if d.startswith('animkit_'))

included = {}
private_headers = set()
for module in declared:
    deps = set()
    for base in ('include/animkit', 'src/animkit'):
        folder = os.path.join(root, base, module)
        if not os.path.isdir(folder):
            continue
        for f in os.listdir(folder):
            if base == 'src/animkit' and f.endswith('.h'):
                private_headers.add('animkit/%s/%s' % (module, f))
            for inc in re.findall(r'#include "animkit/(\w+)/', open(os.path.join(folder, f), encoding='utf-8').read()):
                if inc != module:
                    deps.add(inc)
    included[module] = sorted(deps)

for module in sorted(declared):
    folder = os.path.join(root, 'include/animkit', module)
    for f in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        for inc in re.findall(r'#include "(animkit/\w+/\w+\.h)"', open(os.path.join(folder, f), encoding='utf-8').read()):
            if inc in private_headers:
                errors.append('public header include/animkit/%s/%s includes the private %s' % (module, f, inc))

doc = open(os.path.join(root, 'docs/ARCHITECTURE.md'), encoding='utf-8').read()
table = {}
section = doc.split('## Dependencies', 1)
if len(section) < 2:
    errors.append('docs/ARCHITECTURE.md has no "## Dependencies" section')
else:
    for line in section[1].split('\n## ', 1)[0].splitlines():
        cells = [c.strip().strip('`') for c in line.strip().strip('|').split('|')]
        if len(cells) >= 2 and cells[0] in declared:
            table[cells[0]] = sorted(c.strip().strip('`') for c in cells[1].split(',') if c.strip() and c.strip() != '–')

for module in sorted(declared):
    if included[module] != declared[module]:
        errors.append('%s: CMakeLists.txt declares %s, its sources include %s' % (module, declared[module], included[module]))
    if table.get(module) != declared[module]:
        errors.append('%s: ARCHITECTURE.md says %s, CMakeLists.txt declares %s' % (module, table.get(module), declared[module]))
    if not os.path.isdir(os.path.join(root, 'tests', module)):
        errors.append('%s: no tests/%s/' % (module, module))
for module in sorted(set(table) - set(declared)):
    errors.append('%s: in ARCHITECTURE.md but not a module' % module)

for e in errors:
    print('architecture: ' + e)
sys.exit(1 if errors else 0)
