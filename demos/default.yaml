# The demo `demokit play` shows: every built-in effect, cut to the music on the bar.
# Everything in it is made by demokit itself: the music (tools/make_music.py), the hall
# scene and its textures (tools/make_scene.py), the camera path (hall.keys, by hand).
#
# Palette plan (one 256-colour palette shared by all clips):
#   0        background (black)
#   1..127   the main effect of each part
#   128..191 a second object or a background behind a 3D object
#   192..239 background pictures and plasmas
#   240..249 text (ink + shadow pairs)
#   250      transitions
title: demokit - the default demo
screen:
  size: 320x200
  background: 0
music: music.ogg
tempo:
  bpm: 125
  rows_per_beat: 4
  beats_per_bar: 4
palette:
  - {range: 0, colour: "#000000"}
  - {range: [192, 239], gradient: ["#100020", "#402080", "#10a0c0", "#e0f0ff", "#402080", "#100020"]}

clips:
  # --- 0:0 title ------------------------------------------------------------------
  - effect: image
    name: title-sky
    start: 0:0
    end: 4:0
    palette: [192, 239]
    params: {texture: clouds, palette: sunset, fit: cover, zoom: 1.4, scroll_x: -12, tile: true}
  - effect: text
    name: title
    start: 0:2
    end: 4:0
    layer: 2
    palette: [240, 241]
    params: {text: "DEMOKIT", scale: 6, y: 0.38, mode: typewriter, cps: 4, ink: "#ffffff", shadow_ink: "#401020"}
  - effect: text
    name: subtitle
    start: 2:0
    end: 4:0
    layer: 2
    palette: [242, 243]
    params: {text: "a 1998 software 3D engine\nin Python and numba", scale: 1.5, y: 0.7, mode: typewriter, cps: 18,
             ink: "#ffe0a0", shadow_ink: "#301000"}

  # --- 4:0 the tunnel ---------------------------------------------------------------
  - effect: tunnel
    name: tunnel
    start: 4:0
    end: 8:0
    palette: [1, 127]
    params:
      texture: checker
      palette: fire
      repeat: 4
      fog: 0.7
      speed: 1.0
      spin: 0.05
      centre_x: {keys: [[0b, 0.0], [8b, 0.4, smooth], [16b, -0.3]]}
      centre_y: {keys: [[0b, 0.0], [8b, -0.3, smooth], [16b, 0.2]]}
  - effect: tunnel
    name: vortex
    start: 8:0
    end: 12:0
    palette: [1, 127]
    params:
      texture: marble
      palette: ice
      radius: 0.5
      repeat: 2
      speed: 1.5
      spin: -0.2
      centre_x: {keys: [[0b, -0.3], [8b, 0.3, smooth], [16b, 0.0]]}
      centre_y: {keys: [[0b, 0.2], [8b, -0.2, smooth], [16b, 0.0]]}
  - effect: solid
    name: scroller-band
    start: 8:0
    end: 12:0
    layer: 1
    params: {index: 0, top: 0.78, bottom: 0.96}
  - effect: text
    name: scroller
    start: 8:0
    end: 12:0
    layer: 2
    palette: [244, 245]
    params: {text: "GREETINGS TO THE READERS OF PC UNDERGROUND ... TUNNEL, ROTOZOOM, WATER: THE NEXT ISSUE, TODAY ...",
             mode: scroll_left, speed: 90, x: 1.0, y: 0.87, align: left, scale: 2, wave: 3, wavelength: 60,
             ink: "#ffffa0", shadow_ink: "#402000"}
  - effect: transition
    name: to-rotozoom
    start: 11:3
    end: 12:0
    layer: 3
    palette: 250
    params: {mode: circle, colour: "#000000"}

  # --- 12:0 rotozoom: driven by the music (demokit analyse music.ogg) ----------------
  - effect: rotozoom
    name: rotozoom
    start: 12:0
    end: 20:0
    palette: [1, 127]
    params:
      texture: marble
      palette: rainbow
      spin: 25
      # the keyed zoom, plus up to 0.8 more whenever the bass hits
      zoom: {audio: bass, release: 0.12, range: [0, 0.8], keys: [[0b, 0.6], [16b, 2.5, smooth], [32b, 0.8]]}
      pulse: 0
  - effect: text
    name: rotozoom-title
    start: 16:0
    end: 20:0
    layer: 2
    palette: [240, 241]
    params: {text: "ROTOZOOM", scale: 4, y: 0.5, mode: static, wavelength: 90, wave_speed: 1.5, ink: "#ffffff",
             wave: {audio: treble, release: 0.1, range: [2, 14]}}
  - effect: transition
    name: to-water
    start: 19:2
    end: 20:0
    layer: 3
    palette: 250
    params: {mode: dissolve, colour: "#000000"}

  # --- 20:0 water -------------------------------------------------------------------
  - effect: water
    name: water
    start: 20:0
    end: 28:0
    palette: [1, 127]
    params: {texture: clouds, palette: ocean, drops: 4, seed: 7}
  - effect: text
    name: water-title
    start: 22:0
    end: 26:0
    layer: 2
    palette: [240, 241]
    params: {text: "rain on a pond\n(60 steps a second)", scale: 2, y: 0.2, mode: typewriter, cps: 10,
             ink: "#e0ffff", shadow_ink: "#002040"}
  - effect: transition
    name: to-envmap
    start: 27:3
    end: 28:0
    layer: 3
    palette: 250
    params: {mode: blinds, colour: "#ffffff"}

  # --- 28:0 environment map and Phong ---------------------------------------------
  - effect: plasma
    name: envmap-plasma
    start: 28:0
    end: 32:0
    palette: [192, 239]
    params: {speed: 0.5, scale: 1.5}
  - effect: image
    name: phong-backdrop
    start: 32:0
    end: 36:0
    palette: [192, 239]
    params: {texture: clouds, palette: sky, fit: cover, scroll_x: 20, tile: true}
  - effect: envmap
    name: envmap
    start: 28:0
    end: 32:0
    layer: 1
    palette: [1, 127]
    params:
      shape: torus
      env: chrome
      palette: chrome
      rotation: [70, 0, 0]
      spin: [20, 60, 0]
      position: {keys: [[0b, [0, 0, 6]], [4b, [0, 0, 3.2], smooth], [12b, [-0.6, 0.2, 3.6], smooth], [16b, [0, 0, 3.2]]]}
  - effect: envmap
    name: envmap-textured
    start: 30:0
    end: 32:0
    layer: 1
    palette: [128, 191]
    params: {shape: sphere, texture: marble, texture_palette: copper, env: blob, rotation: [0, 0, 0], spin: [10, 90, 0],
             position: [1.8, -0.7, 4.5], scale: 0.55}
  - effect: phong
    name: phong-env
    start: 32:0
    end: 34:0
    layer: 1
    palette: [1, 127]
    params:
      shape: knot
      mode: env
      palette: gold
      spin: [30, 50, 0]
      light: {keys: [[0b, [-1, 1, 1]], [8b, [1, 0.5, 1], smooth]]}
      spot: 0.25
  - effect: phong
    name: phong-true
    start: 34:0
    end: 36:0
    layer: 1
    palette: [1, 127]
    params:
      shape: vase
      mode: "true"
      palette: ice
      rotation: [10, 0, 0]
      spin: [0, 70, 0]
      light: {keys: [[0b, [1, 1, 1]], [8b, [-1, 0.3, 1], smooth]]}
      spot: 0.2
      strength: 1.0
  - effect: text
    name: phong-title
    start: 32:0
    end: 36:0
    layer: 2
    palette: [240, 241]
    params: {text: "phong: env map | per pixel", scale: 1.5, y: 0.93, ink: "#ffffff"}
  - effect: transition
    name: to-scene
    start: 35:2
    end: 36:0
    layer: 3
    palette: 250
    params: {mode: diamond, colour: "#000000"}

  # --- 36:0 the 3D scene --------------------------------------------------------------
  - effect: scene3d
    name: hall
    start: 36:0
    end: 44:0
    palette: [1, 191]
    params:
      scene: hall.asc
      animation: hall.keys
      shading: texture_gouraud
      textures: "MARBLE=hall_marble.png, FLOOR=hall_floor.png, GOLD=hall_gold.png, BEAM=hall_beam.png"
      background: "#0a0818"
  - effect: text
    name: hall-title
    start: 37:0
    end: 40:0
    layer: 2
    palette: [240, 241]
    params: {text: "ASC + key-file camera", scale: 1.5, y: 0.08, ink: "#ffffff"}
  - effect: transition
    name: to-credits
    start: 43:2
    end: 44:0
    layer: 3
    palette: 250
    params: {mode: wipe_down, colour: "#000000"}

  # --- 44:0 credits -------------------------------------------------------------------
  - effect: image
    name: credits-marble
    start: 44:0
    end: 48:0
    palette: [192, 239]
    params: {texture: marble, palette: ice, fit: cover, zoom: 1.2, scroll_y: -10, tile: true}
  - effect: text
    name: credits
    start: 44:0
    end: 48:0
    layer: 2
    palette: [240, 241]
    params:
      text: "demokit\n\ncode, music, meshes\nand textures:\nall made by demokit\n\nafter PC Underground,\nPC Magazin 9/1998\n\nthanks for watching"
      mode: scroll_up
      y: 1.6
      speed: 34
      scale: 2
      ink: "#ffffff"
      shadow_ink: "#000040"

palette_events:
  - {fade: "#000000", start: 0:0, length: 1:0, from: 1, to: 0}
  - {flash: "#ffffff", start: 4:0, length: 2b}
  - {flash: "#ffffff", start: 8:0, length: 1b}
  - {cycle: [1, 127], start: 8:0, end: 12:0, speed: 8}
  - {flash: "#ffffff", start: 12:0, length: 2b}
  - {flash: "#ffffff", start: 13:0, length: 1b}
  - {flash: "#ffffff", start: 14:0, length: 1b}
  - {flash: "#ffffff", start: 15:0, length: 1b}
  - {flash: "#ffffff", start: 16:0, length: 2b}
  - {flash: "#ff8040", on: beats, start: 17:0, end: 19:2, decay: 0.5b, range: [1, 127]}
  - {fade: "#000000", start: 20:0, length: 2:0, from: 1, to: 0}
  - {flash: "#ffffff", start: 28:0, length: 2b}
  - {flash: "#a0c0ff", start: 29:0, length: 1b}
  - {flash: "#a0c0ff", start: 30:0, length: 1b}
  - {flash: "#a0c0ff", start: 31:0, length: 1b}
  - {flash: "#ffffff", start: 32:0, length: 2b}
  - {flash: "#ffe080", start: 33:0, length: 1b}
  - {flash: "#ffffff", start: 34:0, length: 2b}
  - {flash: "#ffe080", start: 35:0, length: 1b}
  - {flash: "#ffffff", start: 36:0, length: 2b}
  - {flash: "#ffffff", start: 40:0, length: 1b}
  - {fade: "#000000", start: 46:0, length: 2:0}
markers:
  title: 0:0
  tunnel: 4:0
  vortex: 8:0
  rotozoom: 12:0
  water: 20:0
  envmap: 28:0
  phong: 32:0
  scene: 36:0
  credits: 44:0
duration: 48:0
