/* design.js -- the design the page opens with.  `somac explore DESIGN`
 * replaces this file with {name, ini, sets}; here: the paper's default. */
window.SOMAC_PRELOAD = null;
