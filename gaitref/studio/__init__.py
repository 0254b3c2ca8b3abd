"""gaitref studio: author, check and play gaits in the browser (``gaitref studio``; the ``studio`` extra).

:mod:`.session` holds the state and the work (re-make, check, save) and is tested without a browser;
:mod:`.launch` opens what the command line names; :mod:`.view` draws robots and paths in viser's scene;
:mod:`.app` is the page.
"""
