"""pyoptc.viz: pictures of robots and motions: the stick figure and its GIF (animation), the
self-contained interactive HTML page (html_viewer, from viewer_template.html), the PNG plots the
commands write (plots) and IPOPT's progress as one terminal line while a problem solves
(progress). Output only: these modules draw what they are given and must not compute dynamics
beyond frame poses, change a solve they show, or import the CLI. matplotlib, Pillow and tqdm are
imported when a picture is drawn, not here.
"""
