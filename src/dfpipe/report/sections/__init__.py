"""One module per report section; each builds ``html.Section`` objects from stage outputs.

A section whose input file is absent comes back marked absent ("not part of
this study"); a file that is present but unreadable raises ``InputError``.
"""
