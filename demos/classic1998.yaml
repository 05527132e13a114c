# The scenes of "Tuning am Grafikmotor" (PC Underground, PC Magazin 9/1998), replayed.
#
# The files are not part of demokit: point it at the folder of the article's data
# (the DATA folder of 199809.zip, with derived/LUDWIG.ASC and derived/PCMAG.ASC, the ASC
# exports of LUDWIG.3DS and PCMAG.3DS):
#
#   demokit play classic1998 --assets DIR        (the bundled copy of this script)
#   demokit render classic1998 --assets DIR -o classic.mp4
#
# Relative file names below are looked up in DIR first, then next to this script
# (which is where music.ogg comes from).
title: PC Underground 9/1998 - LUDWIG and PCMAG
screen:
  size: 320x200
music: music.ogg
tempo:
  bpm: 125
  beats_per_bar: 4
palette:
  - {range: 0, colour: "#000000"}

clips:
  - effect: text
    name: intro
    start: 0:0
    end: 2:0
    palette: [240, 241]
    params: {text: "PC UNDERGROUND\n9/1998\n\nTuning am Grafikmotor", scale: 2, mode: typewriter, cps: 20}

  # LUDWIG: 401 frames at 30 fps, the bust textured with TEXTURE.BMP and Gouraud-lit
  - effect: scene3d
    name: ludwig
    start: 2:0
    length: 13.4
    palette: [1, 239]
    params:
      scene: derived/LUDWIG.ASC
      animation: LUDWIG.VUE
      shading: texture_gouraud
      textures: "ASPHALT=TEXTURE.BMP"
  - effect: text
    name: ludwig-title
    start: 2:0
    length: 4b
    layer: 2
    palette: [240, 241]
    params: {text: "LUDWIG.ASC + LUDWIG.VUE", scale: 1.5, y: 0.08}

  # the same bust as an environment-mapped and a Phong-lit object
  - effect: envmap
    name: ludwig-chrome
    start: 9:0
    length: 8b
    palette: [1, 127]
    params: {mesh: derived/LUDWIG.ASC, env: chrome, palette: chrome, rotation: [0, 0, 0], spin: [0, 45, 0], position: [0, 0, 2.6]}
  - effect: phong
    name: ludwig-phong
    start: 11:0
    length: 8b
    palette: [1, 127]
    params: {mesh: derived/LUDWIG.ASC, mode: "true", palette: copper, rotation: [0, 0, 0], spin: [0, -45, 0], position: [0, 0, 2.6]}

  # PCMAG: 501 frames, the temple with its four textures (matched to materials by name)
  - effect: scene3d
    name: pcmag
    start: 13:0
    length: 16.7
    palette: [1, 239]
    params:
      scene: derived/PCMAG.ASC
      animation: PCMAG.VUE
      shading: texture_gouraud
      textures: "SAND.BMP, SKY.BMP, METAL7.BMP, BENEDETI.BMP"
  - effect: text
    name: pcmag-title
    start: 13:0
    length: 4b
    layer: 2
    palette: [240, 241]
    params: {text: "PCMAG.ASC + PCMAG.VUE", scale: 1.5, y: 0.08}
  - effect: text
    name: outro
    start: 22:0
    end: 24:0
    palette: [240, 241]
    params: {text: "3D Studio files by C. Dachsbacher\nand N. Pipenbrinck (MIT licence)\n\nplayed by demokit", scale: 1.5}

palette_events:
  - {fade: "#000000", start: 0:0, length: 1:0, from: 1, to: 0}
  - {flash: "#ffffff", start: 2:0, length: 2b}
  - {flash: "#ffffff", start: 9:0, length: 1b}
  - {flash: "#ffffff", start: 13:0, length: 2b}
  - {fade: "#000000", start: 23:0, length: 1:0}
duration: 24:0
