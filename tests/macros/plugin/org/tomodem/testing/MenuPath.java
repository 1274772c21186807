package org.tomodem.testing;

import ij.Menus;

import java.awt.Menu;
import java.awt.MenuBar;
import java.awt.MenuItem;

/**
 * For the GUI test: where a command sits in ImageJ's menu bar, e.g. "Plugins&gt;TomoDEM" for
 * "About TomoDEM". Macros call it with {@code call("org.tomodem.testing.MenuPath.of", label)}.
 */
public final class MenuPath {
    private MenuPath() {}

    /** The menu path of the item labelled label, or "" if no menu holds it. */
    public static String of(String label) {
        MenuBar bar = Menus.getMenuBar();
        if (bar == null) return "";
        for (int i = 0; i < bar.getMenuCount(); i++) {
            String found = find(bar.getMenu(i), label);
            if (found != null) return found;
        }
        return "";
    }

    private static String find(Menu menu, String label) {
        for (int i = 0; i < menu.getItemCount(); i++) {
            MenuItem item = menu.getItem(i);
            if (item instanceof Menu) {
                String found = find((Menu) item, label);
                if (found != null) return menu.getLabel() + ">" + found;
            } else if (item != null && label.equals(item.getLabel())) {
                return menu.getLabel();
            }
        }
        return null;
    }
}
